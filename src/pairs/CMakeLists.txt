# glidr_pairs: the paper's paired-scan generation from labelled sequences. No Torch.
glidr_library(pairs SOURCES pairs.cpp generate.cpp DEPS glidr_data)
