#pragma once
// The Torch-linked figures: GLiDR inference on the real scan (and against the machine's sgemm
// floor), a training step, exact H0, the whole augmentation path, and the certified EMD.
#include <nlohmann/json.hpp>

#include <filesystem>

#include "bench/figures/workloads.hpp"
#include "data/projection.hpp"
#include "model/loss.hpp"
#include "model/network.hpp"

namespace glidr::bench {

/// A GLiDR network in evaluation mode and the real scan as its input at the network's height x
/// width (16 x 128 sparse, 64 x 128 dense); with `every_pixel_valid`, each empty pixel holds a
/// copy of a random valid point moved by up to 0.25 m (fixed seed), so that inference runs every node.
/// facts: valid_nodes, gflop (nominal, all nodes).
Workload infer_workload(model::Generator& net, bool every_pixel_valid);

/// One Adam step at batch `scans` (the scan with a little noise) with the given topology terms.
/// facts: scans.
Workload train_workload(model::Generator& net, model::Topology topology, int scans = 8);

/// DSLR at 16 x 128 (model/dslr.hpp): one stage-2 step (autoencoder and discriminator together)
/// and one stage-3 step (the dynamic encoder against the discriminator), each at batch `scans`.
/// facts: scans (both steps').
Workload dslr_train_workload(int scans = 8);

/// Exact H0 of `points` random points in 512-d (the Gram product on both cores): 2,048 is a
/// sparse scan's node count, 8,192 a dense one's.
Workload h0_workload(int points = 2048);

/// Read, project, infer, mask and write the real scan with `checkpoint` (2 threads).
Workload augment_workload(const std::filesystem::path& checkpoint);

/// The certified EMD of the real frame's points in the 16 x 128 (`beam_stride` 4) or 64 x 128
/// (1) image against a jittered, shuffled copy (0.3 m per axis): the size and structure of an
/// output-target pair. facts: points, certified_gap.
Workload emd_workload(int beam_stride = data::kSparseBeamStride);

/// Multiply-add FLOPs of one GlidrNet forward over `nodes` nodes: the kNN Gram products of every
/// layer, its node-wise linear maps and the decoder (nominal: the full N x N products).
double glidr_flops(const model::NetOptions& options, double nodes);
/// Time of one square sgemm of `flops` FLOPs on both cores.
double sgemm_ms(double flops, int repeats);

/// Augmenter.augment from Python minus the C++ call under it, on the real scan with `checkpoint`
/// and 2 threads (the median of back-to-back pairs, ms, in one Python process); null without the Python module
/// (bench/figures/python_overhead.cpp).
nlohmann::json python_overhead_ms(const std::filesystem::path& checkpoint, int repeats);

/// ddp_scaling_2x1: `glidr` (this binary) training as 2 ranks x 1 thread over 1 process x 1 thread
/// at the same global batch, the median over five interleaved pairs of runs (each pair's ratio in
/// ddp_scaling_2x1_pairs), and ddp_allreduce_ms, one step's gradient all-reduce (with
/// ddp_scans_per_s_1x1 and _2x1, those of the median pair; nulls when a run failed). bench/figures/ddp_scaling.cpp.
nlohmann::json ddp_figures(const std::filesystem::path& glidr);

/// ros_latency_ms (median) and ros_latency_p95_ms: `glidr ros` (this binary) on 30 real scans played
/// at 10 Hz through a roscore on a loopback port, from receipt to publication, with ros_dropped and
/// ros_received (nulls when the run failed). bench/figures/ros_latency.cpp.
nlohmann::json ros_figures(const std::filesystem::path& glidr);

/// infer_ms, infer_floor_ratio, infer_all_valid_ms, ..., blas_core, augment_ms, emd_ms, emd_dense_ms, h0_ms,
/// py_augment_overhead_ms, train_scans_per_s, train_scans_per_s_matched, train_dslr_scans_per_s; the dense 64 x 128
/// setting's infer_dense_ms (and its floor ratio, valid nodes) and train_dense_scans_per_s (batch 4,
/// the paper's terms; _authors_code: the shipped term).
nlohmann::json model_figures(int repeats);

}  // namespace glidr::bench
