-- An uncaught error prints "file:line: message" and a traceback, exit code 1.
-- expect-exit: 1
-- expect-stderr: state_error_traceback.lua:7: boom
-- expect-stderr: stack traceback:
-- expect-stderr: state_error_traceback.lua:9: in main chunk
local function inner()
  error("boom")
end
inner()
