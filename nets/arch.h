#pragma once
// Architecture descriptions: a short text that builds a Network, editable without
// recompiling.
//
// Grammar (stages separated by '|', words by spaces; case-sensitive):
//   description := "in" CxHxW ( "|" stage )*
//   stage       := "conv" KHxKW OUT [ "s"S | "s"SHxSW ] [ "p"P | "p"PHxPW ] [ act ]
//                | "fc" OUT [ act ]
//                | "flatten"
//                | "cond" K
//                | "select" K
//                | act
//   act         := "relu" | "tanh" | "sigmoid"
// "conv 5x5 24 s2 relu" is a 5×5 convolution to 24 channels, stride 2, no padding,
// followed by a ReLU. "fc" flattens its input implicitly (NCHW order). The last stage's
// outputs are the network outputs (logits for steering bins). A relu after conv/fc is
// fused into that layer's GEMM epilogue (one layer, describe() ends in " relu").
// "cond K" and "select K" make the network take a conditioning input of K categories, one
// per sample beside the frame (nets/conditioning.h): "cond K" flattens and appends the
// category's one-hot (K values) for the next dense layer; "select K" keeps the sample's
// block of the K equal blocks of its input (K output heads side by side, "fc K·N | select
// K"). Every conditioning stage of a network names the same K.
//
// Built-ins (expanded by expand_architecture):
//   "mlp"  = ALVINN (1989): in 1x30x32 | fc 5 sigmoid | fc 30
//            options "mlp:H=8,C=3,N=30" (H hidden units 4–29, C input channels 1 or 3,
//            N outputs 1–200)
//            K=4: a conditioning input of 4 categories appended to the first fc's input
//            ("in 1x30x32 | cond 4 | fc 5 sigmoid | fc 30"); B=4: one output head per
//            category ("... | fc 120 | select 4"); both for "cnn" too
//   "cnn"  = in 1x30x32 | conv 5x5 24 s2 relu | conv 5x5 36 s2 relu
//            | conv 3x3 48 relu | flatten | fc 100 relu | fc 30      (options C, N)
// Sizes of "cnn" for a 30×32 retina: conv1 → 24×13×14, conv2 → 36×5×5, conv3 → 48×3×3
// (432 features). Receptive fields 5, 13 and 21 pixels: each final feature sees about
// two thirds of the image — enough to relate the near road edge to the far one (which
// is what sets the curvature) — and the three strided/unpadded stages shrink 960 pixels
// to 432 features without a pooling layer. ~84k parameters, ~0.5 M multiply-adds per
// frame, so it trains at thousands of samples/s on one core.

#include <cstddef>
#include <memory>
#include <string>

#include "nets/network.h"

namespace alvinn::nets {

// Size limits of a description, checked while it is parsed and before anything is
// allocated, so that a text (or a model file) cannot ask for more memory than any
// ALVINN-sized network needs (the built-in CNN has ~84k parameters and 960 inputs):
// parameters of the whole network, and floats per sample of every activation and of every
// convolution's column matrix (what a workspace allocates per sample).
inline constexpr std::size_t kMaxParameters = std::size_t{1} << 26;    // 256 MiB of floats
inline constexpr std::size_t kMaxSampleFloats = std::size_t{1} << 24;  // 64 MiB per sample
// Most categories a conditioning input may have.
inline constexpr int kMaxConditionCategories = 64;

// Returns the full description for a built-in name with options ("mlp", "mlp:H=8",
// "cnn:C=3"), or `text` unchanged when it is not a built-in. Bad options throw
// alvinn::Error(source, problem).
std::string expand_architecture(const std::string& text, const std::string& source);

// True when text names a built-in ("mlp", "cnn", with or without options).
bool is_builtin_architecture(const std::string& text);

// Builds the network (weights all zero; call init) for a description or built-in.
// Every syntax or shape problem, and a network beyond the size limits above, throws
// alvinn::Error(source, problem) naming the character position (1-based) and the
// offending word.
Network build_network(const std::string& text, const std::string& source);

// The parameter count of the network build_network would make, without allocating its
// parameters (for readers that compare it with what a file holds first). Throws like
// build_network.
std::size_t architecture_parameters(const std::string& text, const std::string& source);

}  // namespace alvinn::nets
