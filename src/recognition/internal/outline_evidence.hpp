#pragma once
// Outline evidence for hypothesis verification (HypothesisVerificationResult::outline_pixels): does the scene
// drop away beyond a hypothesis's outline, as beyond a part's edge, or continue its face?
#include "recognition/internal/range_image.hpp"
#include "rpk/recognition/hypothesis_verification.hpp"

namespace rpk::recognition::internal {

/// Smallest extent of the points along their principal axes: a washer's thickness, a shaft's diameter.
float principal_thickness(const PointCloud& cloud);

struct OutlineCount {
  int samples = 0;  ///< the scene beyond lies on or behind the face's continuation
  int flush = 0;    ///< of those, on it
};

/// The hypothesis's faces toward the sensor are drawn with splats wide enough to close the gaps between model
/// points (the verification's splats leave holes in a sparse model, and every hole would look like an outline),
/// and the drawing is closed. At each drawn pixel on the measured surface, on a face toward the sensor
/// (outline_min_facing), whose neighbour in an image direction is not drawn, the scene outline_gap pixels
/// beyond is compared with the measured face extrapolated from as far inside. `model` in its own frame, posed
/// by (R, t); `tree` over its points, `spacing` their median spacing; `tol` the depth tolerance.
OutlineCount count_outline(const RangeImage& img, const PointCloud& model, const Eigen::Matrix3f& R, const Vector3f& t,
                           const KdTree& tree, float spacing, float tol, const HypothesisVerificationSettings& s);

}  // namespace rpk::recognition::internal
