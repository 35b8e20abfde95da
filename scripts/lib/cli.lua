-- cli: option parsing for xgrasp subcommands, with generated --help and clear errors.
--
--   local cli = require("cli")
--   local opt = cli.parse({
--     command = "atlas", summary = "...", usage = "--gripper NAME|PATH --out DIR",
--     options = {
--       { "gripper", arg = "NAME|PATH", help = "...", required = true },
--       { "res-mm", arg = "MM", help = "...", default = 1.5, type = "number" },
--       { "no-cache", help = "...", flag = true },
--       { "loss", arg = "NAME", help = "...", default = "a", choices = { "a", "b" } },
--       { "mesh", arg = "FILE", help = "...", multi = true },  -- repeatable: a list
--     },
--   }, arg)
--   opt.res_mm, opt.no_cache, opt.gripper, opt.positional = { ... }
--
-- Errors print "xgrasp COMMAND: message" and exit with status 2; --help prints and exits 0.
local M = {}

local function key_of(name)
  return (name:gsub("-", "_"))
end

function M.help_text(spec)
  local lines = { ("usage: xgrasp %s %s"):format(spec.command, spec.usage or "[options]"), "" }
  if spec.summary then
    lines[#lines + 1] = spec.summary
    lines[#lines + 1] = ""
  end
  lines[#lines + 1] = "options:"
  for _, o in ipairs(spec.options) do
    local left = "  --" .. o[1] .. (o.arg and (" " .. o.arg) or "")
    local right = o.help or ""
    if o.default ~= nil then right = right .. (" (default: %s)"):format(tostring(o.default)) end
    if o.required then right = right .. " (required)" end
    lines[#lines + 1] = ("%-28s %s"):format(left, right)
  end
  if not spec.no_strict then
    lines[#lines + 1] = ("%-28s %s"):format("  --strict", "refuse a gripper whose check warns (widths, centre)")
  end
  lines[#lines + 1] = ("%-28s %s"):format("  --help", "show this help")
  if spec.epilog then
    lines[#lines + 1] = ""
    lines[#lines + 1] = spec.epilog
  end
  return table.concat(lines, "\n")
end

function M.fail(command, message)
  io.stderr:write(("xgrasp %s: %s\n"):format(command, message))
  xg.exit(2)
end

function M.parse(spec, argv)
  local by_name, out = {}, { positional = {} }
  for _, o in ipairs(spec.options) do
    by_name[o[1]] = o
    if o.default ~= nil then out[key_of(o[1])] = o.default end
    if o.flag then out[key_of(o[1])] = out[key_of(o[1])] or false end
  end
  local i = 1
  while i <= #argv do
    local a = argv[i]
    if a == "--help" or a == "-h" then
      print(M.help_text(spec))
      xg.exit(0)
    end
    if a == "--strict" and not by_name.strict and not spec.no_strict then
      -- Every command that loads grippers: check warnings refuse them (xg.gripper.set_strict).
      xg.gripper.set_strict(true)
      out.strict = true
      i = i + 1
      goto continue
    end
    local name, inline = a:match("^%-%-([%w%-]+)=(.*)$")
    name = name or a:match("^%-%-([%w%-]+)$")
    if name then
      local o = by_name[name]
      if not o then M.fail(spec.command, ("unknown option --%s (see xgrasp %s --help)"):format(name, spec.command)) end
      local value
      if o.flag then
        value = true
      else
        value = inline
        if value == nil then
          i = i + 1
          value = argv[i]
          if value == nil then M.fail(spec.command, ("--%s needs a value (%s)"):format(name, o.arg or "VALUE")) end
        end
        if o.type == "number" or o.type == "integer" then
          local n = tonumber(value)
          if n == nil or n ~= n then M.fail(spec.command, ("--%s expects a number, got '%s'"):format(name, value)) end
          if o.type == "integer" and math.type(n) ~= "integer" then
            if n == math.floor(n) then n = math.tointeger(n) else
              M.fail(spec.command, ("--%s expects an integer, got '%s'"):format(name, value))
            end
          end
          if o.min and n < o.min then M.fail(spec.command, ("--%s must be >= %s, got %s"):format(name, o.min, value)) end
          if o.max and n > o.max then M.fail(spec.command, ("--%s must be <= %s, got %s"):format(name, o.max, value)) end
          value = n
        end
        if o.choices then
          local known = false
          for _, c in ipairs(o.choices) do known = known or c == value end
          if not known then
            M.fail(spec.command, ("--%s must be one of %s, got '%s'"):format(name, table.concat(o.choices, ", "), value))
          end
        end
      end
      if o.multi then
        -- Repeatable: every occurrence is kept, in order.
        local list = out[key_of(name)]
        if type(list) ~= "table" then list = {} end
        list[#list + 1] = value
        value = list
      end
      out[key_of(name)] = value
    else
      out.positional[#out.positional + 1] = a
    end
    i = i + 1
    ::continue::
  end
  for _, o in ipairs(spec.options) do
    if o.required and out[key_of(o[1])] == nil then
      M.fail(spec.command, ("--%s is required (see xgrasp %s --help)"):format(o[1], spec.command))
    end
  end
  if not spec.positional and #out.positional > 0 then
    M.fail(spec.command, ("unexpected argument '%s'"):format(out.positional[1]))
  end
  return out
end

-- Splits "a,b , c" into { "a", "b", "c" }.
function M.list(text)
  local items = {}
  for item in tostring(text):gmatch("[^,%s]+") do items[#items + 1] = item end
  return items
end

-- Median of a list of numbers.
function M.median(values)
  local v = {}
  for k, x in ipairs(values) do v[k] = x end
  table.sort(v)
  local n = #v
  if n == 0 then return 0 / 0 end
  if n % 2 == 1 then return v[(n + 1) // 2] end
  return (v[n // 2] + v[n // 2 + 1]) / 2
end

-- A command whose subcommands are scripts xg.home/scripts/FOLDER/NAME.lua, each returning a
-- function of its arguments (xgrasp bench NAME, xgrasp viz NAME): runs NAME with argv[2..], or
-- prints the list for --help (exit 0) or no name (exit 2); an unknown name is a usage error.
-- `noun` names the things listed ("benchmarks", "images").
-- Writes `text` to `path` atomically (a temp file beside it, then renamed): a reader never sees
-- half a file, and an interrupted run leaves the old one. On failure (a full disk, a read-only
-- folder) the temp file is removed and the error names `path`.
function M.write_text(path, text)
  local tmp = path .. ".tmp"
  local f, err = io.open(tmp, "w")
  if not f then error(("cannot write '%s': %s"):format(path, tostring(err)), 2) end
  local wrote, werr = f:write(text)
  local closed, cerr = f:close()  -- a full disk shows here, when the buffer is flushed
  if not wrote or not closed then
    os.remove(tmp)
    error(("cannot write '%s': %s"):format(path, tostring(werr or cerr)), 2)
  end
  local ok, rerr = os.rename(tmp, path)
  if not ok then
    os.remove(tmp)
    error(("cannot write '%s': %s"):format(path, tostring(rerr)), 2)
  end
end

function M.dispatch(command, folder, noun, argv)
  local name = argv[1]
  local available = xg.fs.list(xg.home .. "/scripts/" .. folder, ".lua")
  if name == nil or name == "--help" or name == "-h" then
    print(("usage: xgrasp %s NAME [options]   (xgrasp %s NAME --help for its options)"):format(command, command))
    print(noun .. ": " .. table.concat(available, ", "))
    xg.exit(name == nil and 2 or 0)
  end
  local found = false
  for _, a in ipairs(available) do found = found or a == name end
  if not found then
    M.fail(command, ("unknown %s '%s' (available: %s)"):format((noun:gsub("s$", "")), name,
      table.concat(available, ", ")))
  end
  local rest = {}
  for k = 2, #argv do rest[#rest + 1] = argv[k] end
  dofile(xg.home .. "/scripts/" .. folder .. "/" .. name .. ".lua")(rest)
end

return M
