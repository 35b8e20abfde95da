#pragma once
// The gripper check drawn: every finger's fingertip at full open, half open and closed (light to
// dark in the finger's colour), an arrow per finger from its open to its closed centroid, the
// grasp centre as a cross, and the check's summary and findings underneath. Gripper frame at
// angle 0: +x right, +y up.
#include <opencv2/core.hpp>

#include "core/gripper/check.h"
#include "core/gripper/gripper.h"

namespace xg::viz {

struct GripperCheckPictureOptions {
  int size_px = 600;  // the drawing's width and height before the caption, in [120, 4000]
};

// BGR image; throws xg::Error on a bad size.
cv::Mat gripper_check_picture(const Gripper& gripper, const GripperCheck& check,
                              const GripperCheckPictureOptions& options = {});

}  // namespace xg::viz
