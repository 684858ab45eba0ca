# glidr_sim: the procedural town and the LiDAR simulator (Embree ray casting, TBB). No Torch.
glidr_library(sim
  SOURCES mesh.cpp path.cpp town.cpp town_generate.cpp lidar.cpp ego.cpp raycaster.cpp simulate.cpp
  DEPS glidr_data Eigen3::Eigen
  PRIVATE_DEPS embree TBB::tbb nlohmann_json::nlohmann_json)
