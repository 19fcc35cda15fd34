#pragma once
// Per-pixel input standardisation: each input pixel centred on its mean over a training set
// and divided by its standard deviation (LeCun, Bottou, Orr & Müller, "Efficient BackProp",
// 1998: inputs should have zero mean and similar variance). It matters for ALVINN's MLP:
// camera frames are nearly constant (sky, asphalt, grass) with the road's lines as small
// variations, so with uncentred inputs every gradient step moves all hidden units' sums the
// same way, the sigmoids saturate and the network learns only the output bias.

#include "nets/model.h"
#include "nets/training_set.h"

namespace alvinn::nets {

// Sets spec.pixel_mean and spec.pixel_scale from every sample of `set` (frames of
// spec.shape(), checked): the mean of each pixel and 1 / max(standard deviation,
// min_std); min_std [pixel value] > 0 keeps pixels that never change (sky) from being
// amplified without bound. Throws alvinn::Error when the set is empty.
void fit_pixel_normalisation(const TrainingSet& set, InputSpec& spec, float min_std = 8.0f);

}  // namespace alvinn::nets
