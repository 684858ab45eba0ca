# glidr_view: the 3D viewer page (`glidr view`) over glidr_data: a scan, sequence or augmented
# folder as one self-contained HTML file. No Torch.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/viewer.html GLIDR_VIEWER_HTML)
configure_file(viewer_html.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_html.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS viewer.html)
glidr_library(view
  SOURCES scene.cpp page.cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_html.cpp
  DEPS glidr_data glidr_mask glidr_odometry
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
