-- xgrasp view under Xvfb: the window opens, keys step the angle and the width (checked on the
-- printed state), 'o' saves the view, '?' adds the key help, and a screenshot of the X display
-- shows the same pixels as the saved view. Without a display it fails with a clear message.
local H = dofile(xg.home .. "/tests/lua/helpers.lua")
local C = dofile(xg.home .. "/tests/lua/checks.lua")
local W = H.work
local q = H.quote

H.expect_run(0, nil, "scene", "--synthetic", "--seed", "4", "--out", W .. "/scene")

-- No display: a usage error, not a crash.
local code, out, err = H.run("view", "--scene", W .. "/scene", "--gripper", "wsg50")
-- (ctest may run with a DISPLAY; only check the message when there is none)
if (os.getenv("DISPLAY") or "") == "" then
  C.eq(code, 2, "view without a display exits 2")
  C.contains(out .. err, "no display", "view without a display says so")
end

local function sh(cmd)
  local ok = os.execute(cmd)
  return ok
end
local function read(path)
  local f = io.open(path, "r")
  if not f then return "" end
  local text = f:read("a")
  f:close()
  return text
end

-- A private X server on a free display number.
local display
for n = 90, 140 do
  if not xg.fs.exists("/tmp/.X11-unix/X" .. n) and not xg.fs.exists("/tmp/.X" .. n .. "-lock") then
    display = ":" .. n
    break
  end
end
H.expect(display, "no free X display number")
sh(("(Xvfb %s -screen 0 1600x1000x24 -nolisten tcp > %s 2>&1 & echo $! > %s)"):format(display,
  q(W .. "/xvfb.log"), q(W .. "/xvfb.pid")))
local xvfb = read(W .. "/xvfb.pid"):match("%d+")
local env = "DISPLAY=" .. display .. " "
local function cleanup()
  sh("kill " .. xvfb .. " 2>/dev/null")
end
local ok, failure = pcall(function()
  for _ = 1, 100 do
    if xg.fs.exists("/tmp/.X11-unix/X" .. display:sub(2)) then break end
    sh("sleep 0.1")
  end
  -- An unknown gripper in the cycle list is refused before any window opens.
  sh(("%s%s view --scene %s --gripper wsg50 --grippers wsg50,no_such_gripper > %s 2>&1; echo $? >> %s"):format(env,
    q(H.xgrasp), q(W .. "/scene"), q(W .. "/bad.out"), q(W .. "/bad.out")))
  local bad = read(W .. "/bad.out")
  C.contains(bad, "unknown gripper 'no_such_gripper'", "view names the unknown gripper")
  H.expect(bad:match("2%s*$"), "view exits 2 for an unknown gripper:\n" .. bad)
  sh(("(%s%s view --scene %s --gripper wsg50 --grippers wsg50,robotiq_3f --save-dir %s > %s 2>&1 & echo $! > %s)"):format(
    env, q(H.xgrasp), q(W .. "/scene"), q(W .. "/saved"), q(W .. "/view.out"), q(W .. "/view.pid")))
  local wid = ""
  for _ = 1, 60 do
    sh(env .. "xdotool search --name '^xgrasp view$' > " .. q(W .. "/wid") .. " 2>/dev/null")
    wid = read(W .. "/wid"):match("%d+") or ""
    if wid ~= "" and read(W .. "/view.out"):find("view ", 1, true) then break end
    sh("sleep 0.5")
  end
  H.expect(wid ~= "", "the view window did not appear:\n" .. read(W .. "/view.out"))
  sh(env .. "xdotool windowfocus --sync " .. wid .. " 2>/dev/null; sleep 0.5")
  local function key(k, lines_before)
    sh(env .. "xdotool key --delay 50 " .. k)
    for _ = 1, 40 do  -- wait until the view printed its new state (or saved)
      local n = select(2, read(W .. "/view.out"):gsub("\n", "\n"))
      if n > lines_before then return n end
      sh("sleep 0.25")
    end
    error("the view did not react to key " .. k .. ":\n" .. read(W .. "/view.out"))
  end
  local lines = 1
  lines = key("d", lines)
  lines = key("d", lines)
  lines = key("w", lines)
  lines = key("o", lines)
  lines = key("question", lines)
  lines = key("o", lines)
  sh(env .. "import -window root " .. q(W .. "/shot.png") .. " 2>/dev/null")
  sh(env .. "xdotool getwindowgeometry --shell " .. wid .. " > " .. q(W .. "/geom"))
  lines = key("question", lines)
  lines = key("f", lines)
  lines = key("o", lines)
  sh(env .. "xdotool key q")
  for _ = 1, 40 do
    if sh("! kill -0 " .. read(W .. "/view.pid"):match("%d+") .. " 2>/dev/null") then break end
    sh("sleep 0.25")
  end

  -- The printed states: angle +5 twice, then one width step wider, same point.
  local states = {}
  for u, v, deg, j in read(W .. "/view.out"):gmatch("view%s+wsg50%s+%((%d+), (%d+)%)%s+(%d+) deg%s+width (%d+)") do
    states[#states + 1] = { u = tonumber(u), v = tonumber(v), deg = tonumber(deg), j = tonumber(j) }
  end
  H.expect(#states >= 4, "view printed its states:\n" .. read(W .. "/view.out"))
  C.eq((states[2].deg - states[1].deg) % 360, 5, "d turns by 5 degrees")
  C.eq((states[3].deg - states[1].deg) % 360, 10, "d twice turns by 10 degrees")
  C.eq(states[4].j, math.min(11, states[1].j + 1), "w opens one width step")
  C.eq(states[4].u, states[1].u, "the point stays")

  -- Saved views: the first is the two panels, the second has the key help next to them.
  local first = xg.image.load(W .. "/saved/view-001.png")
  local second = xg.image.load(W .. "/saved/view-002.png")
  C.eq(first:width(), 2 * 224 * 2, "saved view width")
  C.eq(first:height(), 224 * 2 + 26, "saved view height (one caption line)")
  C.eq(second:width(), first:width() + 330, "the help panel is shown")

  -- The fingers view: the same layout, other pixels.
  local third = xg.image.load(W .. "/saved/view-003.png")
  C.eq(third:width(), first:width(), "fingers view width")
  -- The first finger's outline colour (BGR 0, 0, 230) is drawn only in the fingers view.
  local function outline_pixels(img)
    local n = 0
    for sy = 0, img:height() - 1 do
      for sx = 0, img:width() // 2 - 1 do
        local b, g, r = img:get(sx, sy)
        if b == 0 and g == 0 and r == 230 then n = n + 1 end
      end
    end
    return n
  end
  local differ = outline_pixels(third)
  C.eq(outline_pixels(first), 0, "no finger outline in the mask view")
  H.expect(differ > 20, "the fingers view draws something else than the mask view")

  -- The screenshot (taken with the help shown) shows the saved view where the window is.
  local geom = read(W .. "/geom")
  local gx, gy = tonumber(geom:match("X=(%d+)")), tonumber(geom:match("Y=(%d+)"))
  local shot = xg.image.load(W .. "/shot.png")
  H.expect(gx and gy, "window geometry: " .. geom)
  local diff, n = 0, 0
  for sy = 5, second:height() - 5, 23 do
    for sx = 5, second:width() - 5, 29 do
      local b1, g1, r1 = second:get(sx, sy)
      local b2, g2, r2 = shot:get(gx + sx, gy + sy)
      diff = diff + math.abs(b1 - b2) + math.abs(g1 - g2) + math.abs(r1 - r2)
      n = n + 3
    end
  end
  H.expect(diff / n < 6, ("the screenshot differs from the saved view (mean %.1f)"):format(diff / n))
end)
cleanup()
if not ok then error(failure, 0) end
print("view test passed")
