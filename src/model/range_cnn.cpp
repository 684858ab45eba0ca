#include "model/range_cnn.hpp"

#include "core/error.hpp"
#include "model/batchnorm.hpp"
#include "model/network.hpp"

namespace glidr::model {
namespace {

void add_conv_block(torch::nn::Sequential& seq, int in, int out, std::vector<std::int64_t> stride) {
  seq->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)));
  seq->push_back(BatchNorm(BatchNormOptions(out)));
  seq->push_back(torch::nn::LeakyReLU(torch::nn::LeakyReLUOptions().negative_slope(0.2)));
}

void add_deconv_block(torch::nn::Sequential& seq, int in, int out, std::vector<std::int64_t> stride) {
  const std::vector<std::int64_t> output_padding = {stride[0] - 1, stride[1] - 1};
  seq->push_back(torch::nn::ConvTranspose2d(torch::nn::ConvTranspose2dOptions(in, out, 3)
                                                .stride(stride)
                                                .padding(1)
                                                .output_padding(output_padding)
                                                .bias(false)));
  seq->push_back(BatchNorm(BatchNormOptions(out)));
  seq->push_back(torch::nn::LeakyReLU(torch::nn::LeakyReLUOptions().negative_slope(0.2)));
}

}  // namespace

RangeCnnImpl::RangeCnnImpl(const NetOptions& o) : options(o) {
  if (o.height % 4 != 0 || o.width % 8 != 0) throw Error("the CNN needs an image height divisible by 4 and width by 8");
  encoder_ = torch::nn::Sequential();
  add_conv_block(encoder_, input_channels(o), 32, {1, 1});
  add_conv_block(encoder_, 32, 64, {1, 2});
  add_conv_block(encoder_, 64, 128, {2, 2});
  add_conv_block(encoder_, 128, 256, {2, 2});
  decoder_ = torch::nn::Sequential();
  add_deconv_block(decoder_, 256, 128, {2, 2});
  add_deconv_block(decoder_, 128, 64, {2, 2});
  add_deconv_block(decoder_, 64, 32, {1, 2});
  decoder_->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(32, output_channels(o), 3).padding(1)));
  register_module("encoder", encoder_);
  register_module("decoder", decoder_);
}

NetOutput RangeCnnImpl::forward(const torch::Tensor& xyz, const torch::Tensor& valid) {
  NetOutput out;
  split_image_outputs(decoder_->forward(encoder_->forward(nodes_as_image(xyz, valid, options))), xyz, options, out);
  return out;
}

Architecture range_cnn_architecture() {
  Architecture a;
  a.name = "cnn";
  a.make = make_network<ModuleNetwork<RangeCnn>>;
  a.reads_a_range_image = true;
  return a;
}

}  // namespace glidr::model
