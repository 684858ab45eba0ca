# glidr_core: what every module shares and nothing else: the error type, atomic files, progress,
# the point types and the node image. No file format, no Torch.
glidr_library(core SOURCES error.cpp allocator.cpp atomic_file.cpp progress.cpp node_image.cpp DEPS Eigen3::Eigen)
