// BatchNorm as a whole: which parameters are its scale and shift, and the calibration pass, whose
// running statistics must be the plain average of the batches' own.
#include <torch/torch.h>

#include "model/batchnorm.hpp"
#include "model/edgeconv.hpp"
#include "model/network.hpp"
#include "test_util.hpp"

namespace glidr::model {
namespace {

NetOptions small_net(const std::string& arch = "glidr") {
  NetOptions o;
  o.arch = arch;
  o.widths = {16, 32, 32, 64};
  o.decoder = {32, 16, 8};
  o.k = 8;
  o.height = 8;
  o.width = 32;
  return o;
}

TEST(BatchNorm, ScaleAndShiftFormTheirOwnParameterGroup) {
  for (const std::string arch : {"glidr", "cnn"}) {
    Generator net(small_net(arch));
    const auto groups = parameter_groups(*net.module());
    std::set<const void*> batchnorm;
    for (const auto& p : groups.batchnorm) batchnorm.insert(p.data_ptr());
    // Independently of how the layers are written: a BatchNorm parameter is a 1-d parameter of a
    // module with running statistics (an EdgeConv's weight is 2-d).
    const auto buffers = net.module()->named_buffers();
    std::size_t expected = 0;
    for (const auto& item : net.module()->named_parameters()) {
      const auto& key = item.key();
      const auto owner = key.substr(0, key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
      const bool is_bn = item.value().dim() == 1 && buffers.contains(owner + "running_mean");
      EXPECT_EQ(batchnorm.count(item.value().data_ptr()) == 1, is_bn) << arch << " " << key;
      expected += is_bn;
    }
    EXPECT_EQ(groups.batchnorm.size(), expected) << arch;
    EXPECT_EQ(groups.batchnorm.size() + groups.decayed.size(), net.module()->parameters().size()) << arch;
  }
}

/// Every running mean and variance of the network, by name.
std::map<std::string, torch::Tensor> statistics(Generator& net) {
  std::map<std::string, torch::Tensor> out;
  for (const auto& item : net.module()->named_buffers())
    if (item.key().find("running_") != std::string::npos) out[item.key()] = item.value().clone();
  return out;
}

TEST(BatchNorm, CalibrationAveragesTheBatchesStatistics) {
  torch::manual_seed(2);
  Generator net(small_net());
  const std::vector<torch::Tensor> batches = {torch::randn({2, 256, 3}), torch::randn({2, 256, 3}) * 2 + 1};
  const auto valid = torch::ones({2, 256}, torch::kBool);
  auto run = [&](const std::vector<int>& which) {
    recalibrate_batchnorm(*net.module(), int(which.size()),
                          [&](int t) { net.forward(batches[std::size_t(which[std::size_t(t)])], valid); });
    return statistics(net);
  };
  const auto a = run({0}), b = run({1}), both = run({0, 1});
  ASSERT_FALSE(both.empty());
  for (const auto& [name, value] : both)
    EXPECT_TRUE(torch::allclose(value, (a.at(name) + b.at(name)) / 2, 1e-4, 1e-5)) << name;
  // The same batch twice is that batch's statistics; the momenta are restored afterwards.
  const auto twice = run({0, 0});
  for (const auto& [name, value] : twice) EXPECT_TRUE(torch::allclose(value, a.at(name), 1e-5, 1e-6)) << name;
  EXPECT_FALSE(net.module()->is_training());
  for (const auto& m : net.module()->modules()) {
    if (auto* e = m->as<EdgeConvImpl>()) {
      EXPECT_EQ(e->options.momentum(), 0.1);
    }
    if (auto* bn = m->as<BatchNormImpl>()) {
      EXPECT_EQ(bn->options.momentum(), 0.1);
    }
  }
}

}  // namespace
}  // namespace glidr::model
