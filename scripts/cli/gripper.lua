-- Check a gripper: measured finger count, gaps against W(j), stroke, pads, centre, symmetry
local cli = require("cli")

local sub = arg[1]
local rest = {}
for k = 2, #arg do rest[#rest + 1] = arg[k] end
local usage = "check NAME|PATH [--out DIR] [--strict] [--fingers N]"
if sub == nil or sub == "--help" or sub == "-h" then
  print("usage: xgrasp gripper " .. usage .. "\n\n" ..
    "Subcommands:\n" ..
    "  check    measure a gripper's fingertips and compare them with its file (xgrasp gripper check --help)")
  xg.exit(sub == nil and 2 or 0)
end
if sub ~= "check" then cli.fail("gripper", ("unknown subcommand '%s' (known: check)"):format(sub)) end

local opt = cli.parse({
  command = "gripper check",
  usage = "NAME|PATH [--out DIR] [--strict] [--fingers N]",
  summary = "Measures the gripper's fingertips at angle 0 and compares them with its file:\n" ..
    "the finger count, the inner gap at every width index against W(j), the stroke, pad sizes,\n" ..
    "the grasp centre's offset, whether every finger closes toward the centre, and left/right\n" ..
    "symmetry. Prints the table, writes a picture (fingertips at open, half and closed, with\n" ..
    "arrows) and exits 1 on an error (with --strict, on a warning too).",
  positional = true,
  no_strict = true,
  options = {
    { "out", arg = "DIR", help = "write NAME-check.png and NAME-check.json here (created)" },
    { "strict", help = "warnings (widths off by more than 5 %, an off-centre palm) are errors", flag = true },
    { "fingers", arg = "N", help = "the finger count you expect (a sidecar's `fingers` otherwise)", type = "integer", min = 1, max = 8 },
  },
  epilog = "Shipped grippers: " .. table.concat(xg.gripper.list(), ", "),
}, rest)
if #opt.positional ~= 1 then cli.fail("gripper check", "give one gripper NAME or PATH (see --help)") end

-- Loaded unchecked, so that a gripper the check refuses can still be measured and drawn.
local gripper = xg.gripper.load(opt.positional[1], { check = false })
local check_opts = { fingers = opt.fingers }
local r = gripper:check(check_opts)
io.write(r.report)
if opt.out then
  xg.fs.mkdir(opt.out)
  local base = opt.out .. "/" .. xg.fs.safe_name(gripper:name()) .. "-check"
  gripper:check_picture(check_opts):save(base .. ".png")
  local doc = {
    gripper = gripper:name(), kind = gripper:kind(), fingers = r.fingers, gap_mode = r.gap_mode,
    width_mm = r.width_mm, gap_mm = r.gap_mm, stroke_mm = r.stroke_mm,
    max_width_error_mm = r.max_width_error_mm, centre_offset_mm = r.centre_offset_mm,
    mirror_iou_x = r.mirror_iou_x, mirror_iou_y = r.mirror_iou_y, fingers_measured = r.finger_measures,
    findings = r.findings, errors = r.errors, warnings = r.warnings,
  }
  xg.json.write(base .. ".json", doc)
  print("picture   " .. base .. ".png")
  print("report    " .. base .. ".json")
end
if r.errors > 0 then xg.exit(1) end
if opt.strict and r.warnings > 0 then
  io.stderr:write(("xgrasp gripper check: %d warning(s), errors with --strict\n"):format(r.warnings))
  xg.exit(1)
end
