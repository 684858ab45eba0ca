# glidr_topo: exact 0-dim Rips persistence (MST). No Torch; OpenBLAS for the Gram matrix.
glidr_library(topo SOURCES persistence_h0.cpp levelset_h0.cpp PRIVATE_DEPS ${BLAS_LIBRARIES})
