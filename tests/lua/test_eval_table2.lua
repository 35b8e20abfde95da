-- `xgrasp eval --table 2` on a tiny experiment: the dispatcher, results.json, the markdown table.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")

-- The dispatcher: usage without --table, unknown tables and methods are errors.
H.expect_run(2, "tables: 2", "eval")
H.expect_run(0, "usage: xgrasp eval --table N", "eval", "--help")
H.expect_run(2, "no table '9'", "eval", "--table", "9", "--out", H.work .. "/x")
H.expect_run(2, "unknown method 'nope'", "eval", "--table", "2", "--methods", "nope", "--out", H.work .. "/x")
H.expect_run(0, "--attempts", "eval", "--table", "2", "--help")

-- Two objects (one simple, one complex), one pose each, one gripper, both methods.
local out = H.work .. "/t2"
local text = H.expect_run(0, "| wsg50 |", "eval", "--table", "2", "--objects", "2", "--simple", "1",
  "--attempts", "1", "--grippers", "wsg50", "--out", out)
H.expect(text:find("XGrasp Simple", 1, true) and text:find("Rule (GT masks) Total", 1, true), text)
local md = assert(io.open(out .. "/table2.md")):read("a")
H.expect(md:find("| **all** |", 1, true), md)
local r = xg.json.read(out .. "/results.json")
H.expect(r.format == "xgrasp-eval-table2" and r.objects == 2 and r.simple == 1 and r.complex == 1, "header")
H.expect(#r.trials == 4, "2 objects x 1 pose x 1 gripper x 2 methods = 4 trials, got " .. #r.trials)
local kinds = {}
for _, t in ipairs(r.trials) do
  H.expect(t.gripper == "wsg50" and (t.method == "xgrasp" or t.method == "rule"), "trial fields")
  H.expect(type(t.success) == "boolean" and type(t.outcome) == "string", "trial outcome")
  kinds[t.complex and "complex" or "simple"] = true
end
H.expect(kinds.simple and kinds.complex, "both kinds of object")
local s = r.summary.wsg50
H.expect(s.xgrasp.simple_n == 1 and s.rule.complex_n == 1, "summary counts")
H.expect(s.rule.total >= 0 and s.rule.total <= 1, "rates")
print("test_eval_table2: ok")
