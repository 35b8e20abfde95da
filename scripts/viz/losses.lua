-- Training loss curves of a model (its losses.csv)
local cli = require("cli")
local models = require("models")
return function(argv)
  local command = "viz losses"
  local opt = cli.parse({
    command = command,
    usage = "[--model DIR | --csv FILE] [--log] --out F.png",
    summary = "Plots the GPP and AWP training and validation losses per epoch from a model folder's\n" ..
      "losses.csv (written by xgrasp train).",
    options = {
      { "model", arg = "DIR", help = "model folder", default = models.default },
      { "csv", arg = "FILE", help = "a losses.csv instead of the model's" },
      { "log", help = "logarithmic loss axis", flag = true },
      { "out", arg = "FILE", help = "PNG to write", required = true },
    },
  }, argv)
  if not tostring(opt.out):lower():match("%.png$") then cli.fail(command, "--out must name a .png file") end
  local file = opt.csv or (models.resolve(opt.model) .. "/losses.csv")
  local f = io.open(file, "r")
  if not f then cli.fail(command, ("cannot read '%s'"):format(file)) end
  local header = f:read("l")
  local columns = {}
  for name in tostring(header):gmatch("[^,]+") do columns[#columns + 1] = name end
  if columns[1] ~= "epoch" then
    f:close()
    cli.fail(command, ("'%s' is not a losses.csv (its first column is not 'epoch')"):format(file))
  end
  local series = {}
  for c = 2, #columns do
    if columns[c] ~= "seconds" then series[#series + 1] = { name = columns[c], x = {}, y = {}, column = c } end
  end
  local line_no = 1
  for line in f:lines() do
    line_no = line_no + 1
    local values = {}
    for v in line:gmatch("[^,]+") do values[#values + 1] = tonumber(v) end
    if #values ~= #columns or not values[1] then
      f:close()
      cli.fail(command, ("'%s' line %d: expected %d numbers"):format(file, line_no, #columns))
    end
    for _, s in ipairs(series) do
      s.x[#s.x + 1] = values[1]
      s.y[#s.y + 1] = values[s.column]
    end
  end
  f:close()
  if line_no == 1 then cli.fail(command, ("'%s' has no epochs"):format(file)) end
  local img = xg.viz.plot({ series = series, title = "training losses", x_label = "epoch", y_label = "loss",
    log_y = opt.log })
  img:save(opt.out)
  print(("wrote     %s (%d epochs, %d curves)"):format(opt.out, line_no - 1, #series))
end
