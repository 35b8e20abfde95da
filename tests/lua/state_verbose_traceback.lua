-- --verbose: an input error a binding raises (here an unknown gripper) comes with its traceback,
-- which it does not without the flag (state_sandbox_escape.lua, test_cli_gripper_check.lua).
-- xgrasp-flags: --verbose
-- expect-exit: 1
-- expect-stderr: unknown gripper 'no-such-gripper'
-- expect-stderr: stack traceback:
-- expect-stderr: in main chunk
xg.gripper.load("no-such-gripper")
