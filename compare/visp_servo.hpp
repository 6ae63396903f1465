#pragma once
// ViSP's visual servoing laws as invjac ServoLaws, so invjac's servo loop,
// renderer, convergence test and Monte-Carlo study drive them exactly as
// they drive invjac's own methods.
//  - VispPointsLaw: vpServo (EYEINHAND_CAMERA, pseudo-inverse) on the 4 target
//    corners as vpFeaturePoint, with the interaction matrix at the current
//    points (vpServo::CURRENT), the desired ones (DESIRED) or their mean (MEAN);
//    gain = the scenario's lambda.
//  - VispLuminanceLaw: photometric servoing on vpFeatureLuminance as in ViSP's
//    photometricVisualServoing example: L = interaction matrix of the desired
//    image (constant depth Z = desired depth), Levenberg-Marquardt-like step
//    e = (H + mu diag H)^-1 Lᵀ (I - I*), H = LᵀL, mu = 0.01 (0.0001 after
//    90 iterations), v = -lambda e with lambda = 30 applied for the example's
//    40 ms sampling time, i.e. a twist of -1.2 e per iteration. Full-resolution
//    views of the scenario camera, no smoothing.
#include <memory>
#include <string>

#include "invjac/servo/law.hpp"

namespace invjac {

enum class VispServoKind { Current, Desired, Mean, Luminance };

// "visp-ibvs-current", "visp-ibvs-desired", "visp-ibvs-mean", "visp-photometric".
std::string toString(VispServoKind kind);

// Builds the law for `context` (no learning; the luminance law renders the
// desired view once). Throws std::invalid_argument for an unusable context.
std::unique_ptr<ServoLaw> makeVispLaw(VispServoKind kind, const ServoContext& context);

}  // namespace invjac
