#pragma once
// The default steering-bin layout, written once: nets::BinLayout (what a network outputs) and
// datasets::BinLayout (what an episode file says its labels were made with) both take their
// defaults from here, so a recorded label and a trained output mean the same bins.
//
// Why these values: the built-in tracks need |κ| ≤ ~0.017 1/m when centred (boulevard's 60 m
// corners; the oval's 80 m half circles 0.012) and the expert's corrections from an offset
// pose reach ~0.05. With κmax = 0.1 the 30 bins were 0.0069 1/m wide, so every centred
// label of every track fell within ±2 bins of straight ahead and "within one bin" was
// 100 % from the first epoch: the loss hardly resolved steering. κmax = 0.03 (a 33 m
// radius) keeps 30 bins over the range the roads use (0.0021 1/m per bin, ~0.3° of
// steering at a 2.7 m wheelbase); stronger corrections clamp at the outer bins.

namespace alvinn {

inline constexpr int kDefaultBinCount = 30;               // output units (ALVINN: 30)
inline constexpr double kDefaultKappaMaxPerM = 0.03;      // outer bin centres [1/m]
inline constexpr double kDefaultBinSigma = 2.2360679775;  // hump width [bins]: ALVINN's exp(−d²/10)

}  // namespace alvinn
