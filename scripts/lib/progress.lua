-- progress: a one-line progress bar with rate and ETA on stderr (redrawn at most 4 times a second;
-- plain lines when stderr is not a terminal).
local M = {}
M.__index = M

local function clock() return xg.time.now() end

local function hms(seconds)
  if seconds ~= seconds or seconds == math.huge then return "--:--" end
  seconds = math.floor(seconds + 0.5)
  local h, m, s = seconds // 3600, (seconds % 3600) // 60, seconds % 60
  if h > 0 then return ("%d:%02d:%02d"):format(h, m, s) end
  return ("%02d:%02d"):format(m, s)
end

-- progress.new(total, "label", "scenes") -> bar; bar:step(n) / bar:set(done); bar:finish()
function M.new(total, label, unit)
  return setmetatable({ total = total, done = 0, label = label or "", unit = unit or "items",
    start = clock(), last = -1, tty = os.getenv("TERM") ~= nil and os.getenv("TERM") ~= "dumb" }, M)
end

function M:draw(final)
  local now = clock()
  if not final and now - self.last < 0.25 then return end
  self.last = now
  local elapsed = now - self.start
  local rate = elapsed > 0 and self.done / elapsed or 0
  local eta = rate > 0 and (self.total - self.done) / rate or math.huge
  local width = 30
  local filled = self.total > 0 and math.floor(width * self.done / self.total) or width
  local line = ("%s [%s%s] %d/%d %.2f %s/s ETA %s"):format(self.label, ("#"):rep(filled),
    ("."):rep(width - filled), self.done, self.total, rate, self.unit, hms(eta))
  if self.note then line = line .. "  " .. self.note end
  if self.tty then
    io.stderr:write("\r" .. line .. (final and "\n" or ""))
  elseif final or self.done == 0 or (self.done % math.max(1, self.total // 10) == 0) then
    io.stderr:write(line .. "\n")
  end
end

function M:step(n)
  self.done = self.done + (n or 1)
  self:draw(false)
end

-- bar:set(done{, note}): absolute progress, with an optional note after the ETA (e.g. losses)
function M:set(done, note)
  self.done = done
  self.note = note
  self:draw(false)
end

function M:finish()
  self:draw(true)
  return clock() - self.start
end

-- progress.training(status, report [, prefix]) -> on_step, on_epoch: the callbacks of a trainer
-- (xg.model.train, xg.grconvnet.train): one bar per pass (training, validation) of each epoch,
-- its text from status(p), and after each epoch the line report(e) prints.
function M.training(status, report, prefix)
  local bar, pass
  local function on_step(p)
    local key = p.epoch .. (p.validation and "v" or "t")
    if pass ~= key then
      if bar then bar:finish() end
      bar = M.new(p.steps, ("%sepoch %d/%d %s"):format(prefix or "", p.epoch, p.epochs,
        p.validation and "val  " or "train"), "steps")
      pass = key
    end
    bar:set(p.step, status(p))
  end
  local function on_epoch(e)
    if bar then bar:finish() end
    bar, pass = nil, nil
    print(report(e))
  end
  return on_step, on_epoch
end

return M
