-- Strict globals: reading an undefined global raises; new globals only at top level.
local t = require("checks")
t.fails_with("undefined global 'no_such_global'", function() return no_such_global end)
t.eq(rawget(_G, "no_such_global"), nil, "rawget")

counter = 0  -- top level: allowed
function bump() counter = counter + 1 end  -- assigning an existing global in a function: allowed
bump()
t.eq(counter, 1, "counter")
t.fails_with("assignment to undeclared global 'fresh' inside a function", function() fresh = 1 end)
local chunk = load("defined_by_chunk = true")  -- a loaded chunk's top level is a main chunk
chunk()
t.eq(defined_by_chunk, true, "chunk global")
