# Physics trials in MuJoCo (core/sim/): MJCF built from objects and spec grippers, the top-down
# grasp sequence, parallel trials. A library of its own, libxgrasp_sim.so (MuJoCo, Debian's
# libmujoco-dev, C API, is linked here only), which the Lua bindings load on first use.
set(XG_SIM_SOURCES sim/sim.cpp sim/sim_world.cpp sim/reference.cpp)
