// URDF grippers: the sidecar (Lua, docs/gripper-urdf.md) and the URDF XML it names, through the
// sidecar reader (loader/gripper_loader.cpp), the pre-checks on the XML (depth, link and joint
// counts) and the loader (core/gripper/urdf_gripper.cpp: kinematics, finger links, footprint).
// Input: "SIDECAR\n--8<-- urdf\nURDF"; an input without the marker is the URDF, with a fixed
// sidecar. Mesh files named by the URDF are parsed in the jail's child (core/common/jail.h), as
// in xgrasp itself; the seeds use box, cylinder and sphere geometry only.
#include "core/gripper/urdf_gripper.h"
#include "fuzz/fuzz_util.h"
#include "loader/gripper_loader.h"

namespace {

constexpr const char* kSidecar = R"(return {
  name = "fuzz", source = "fuzz harness", urdf = "gripper.urdf",
  joints = { left = { open = 0.04, closed = 0 }, right = { open = 0.04, closed = 0 } },
  approach = { 0, 0, 1 }, closing_axis = { 1, 0, 0 },
  w_min_mm = 10, w_max_mm = 90, band_mm = 10,
}
)";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& dir = xg::fuzz::clean();
  const auto parts =
      xg::fuzz::split({reinterpret_cast<const char*>(data), size}, "\n--8<-- urdf\n");
  const bool own_sidecar = parts.size() > 1;
  xg::fuzz::write(dir / "sidecar.lua", own_sidecar ? parts[0] : std::string(kSidecar));
  xg::fuzz::write(dir / "gripper.urdf", own_sidecar ? parts[1] : parts[0]);
  xg::fuzz::expect_error_or_value([&] {
    const auto sidecar = xg::lua::read_urdf_sidecar((dir / "sidecar.lua").string());
    const auto gripper = xg::UrdfGripper::load(sidecar);
    std::vector<xg::Bitmap> out(size_t(gripper->finger_count()), xg::Bitmap(65, 65));
    for (double s : {0.0, 1.0}) gripper->rasterize_fingers(s, {65, 0.002}, out);
  });
  return 0;
}
