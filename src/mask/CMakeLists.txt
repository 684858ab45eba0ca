# glidr_mask: label-free ground removal, the static/dynamic mask from an augmented static scan,
# and mask quality against labels. No Torch.
glidr_library(mask SOURCES ground.cpp object_vote.cpp dynamic_mask.cpp mask_quality.cpp mask_picture.cpp DEPS glidr_data Eigen3::Eigen)
