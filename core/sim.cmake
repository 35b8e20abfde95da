# Physics trials in MuJoCo (core/sim/): MJCF built from objects and spec grippers, the top-down
# grasp sequence, parallel trials. MuJoCo (Debian's libmujoco-dev, C API) is linked here only.
list(APPEND XG_CORE_SOURCES sim/sim.cpp sim/sim_world.cpp sim/reference.cpp)
list(APPEND XG_CORE_PRIVATE_LIBS mujoco::mujoco)
