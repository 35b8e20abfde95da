-- Byte writers for the hostile-input corpus (tests/corpus/generate.lua): PNG (stored deflate),
-- TIFF (one uncompressed strip), LZF literals (PCD binary_compressed), base64, FNV-1a 64, a
-- deterministic random stream, and the manifest of each category. No compression library: every
-- byte of every case is written here, so the corpus is the same on every machine.
local L = {}

-- CRC-32 (PNG chunks) and Adler-32 (zlib stream).
local crc_table = {}
for n = 0, 255 do
  local c = n
  for _ = 1, 8 do
    if c & 1 == 1 then c = 0xEDB88320 ~ (c >> 1) else c = c >> 1 end
  end
  crc_table[n] = c
end
function L.crc32(s)
  local c = 0xFFFFFFFF
  for i = 1, #s do c = crc_table[(c ~ s:byte(i)) & 0xFF] ~ (c >> 8) end
  return c ~ 0xFFFFFFFF
end
local function adler32(s)
  local a, b = 1, 0
  for i = 1, #s do
    a = (a + s:byte(i)) % 65521
    b = (b + a) % 65521
  end
  return (b << 16) | a
end

-- A zlib stream of stored (uncompressed) deflate blocks.
function L.zlib(data)
  local parts = { "\x78\x01" }
  local pos, n = 1, #data
  repeat
    local len = math.min(65535, n - pos + 1)
    local final = (pos + len > n) and 1 or 0
    parts[#parts + 1] = string.pack("<BI2I2", final, len, len ~ 0xFFFF) .. data:sub(pos, pos + len - 1)
    pos = pos + len
  until pos > n
  parts[#parts + 1] = string.pack(">I4", adler32(data))
  return table.concat(parts)
end

function L.chunk(kind, data)
  return string.pack(">I4", #data) .. kind .. data .. string.pack(">I4", L.crc32(kind .. data))
end

-- PNG of w x h pixels: colour type (0 grey, 2 RGB), bit depth (8 or 16); pixel(u, v) returns one
-- value per channel (a number for grey, a table of 3 for RGB).
function L.png(w, h, ctype, depth, pixel)
  local rows = {}
  local fmt = depth == 16 and ">I2" or "B"
  for v = 0, h - 1 do
    local row = { "\0" }
    for u = 0, w - 1 do
      local p = pixel(u, v)
      if ctype == 2 then
        row[#row + 1] = string.pack(fmt, p[1]) .. string.pack(fmt, p[2]) .. string.pack(fmt, p[3])
      else
        row[#row + 1] = string.pack(fmt, p)
      end
    end
    rows[#rows + 1] = table.concat(row)
  end
  local ihdr = string.pack(">I4I4BBBBB", w, h, depth, ctype, 0, 0, 0)
  return "\137PNG\r\n\26\n" .. L.chunk("IHDR", ihdr) .. L.chunk("IDAT", L.zlib(table.concat(rows)))
      .. L.chunk("IEND", "")
end

-- Little-endian TIFF, one strip. kind: "f32" (float, metres), "u16", "u8".
function L.tiff(w, h, kind, pixel)
  local fmt, bits, sformat = "<f", 32, 3
  if kind == "u16" then fmt, bits, sformat = "<I2", 16, 1 end
  if kind == "u8" then fmt, bits, sformat = "B", 8, 1 end
  local px = {}
  for v = 0, h - 1 do
    for u = 0, w - 1 do px[#px + 1] = string.pack(fmt, pixel(u, v)) end
  end
  local data = table.concat(px)
  local entries = {
    { 256, 4, w }, { 257, 4, h }, { 258, 3, bits }, { 259, 3, 1 }, { 262, 3, 1 },
    { 273, 4, 8 }, { 277, 3, 1 }, { 278, 4, h }, { 279, 4, #data }, { 339, 3, sformat },
  }
  local ifd = { string.pack("<I2", #entries) }
  for _, e in ipairs(entries) do
    if e[2] == 3 then
      ifd[#ifd + 1] = string.pack("<I2I2I4I2I2", e[1], 3, 1, e[3], 0)
    else
      ifd[#ifd + 1] = string.pack("<I2I2I4I4", e[1], 4, 1, e[3])
    end
  end
  ifd[#ifd + 1] = string.pack("<I4", 0)
  return "II*\0" .. string.pack("<I4", 8 + #data) .. data .. table.concat(ifd)
end

-- LZF with literal runs only (valid input for any LZF decoder).
function L.lzf(data)
  local out, pos = {}, 1
  while pos <= #data do
    local len = math.min(32, #data - pos + 1)
    out[#out + 1] = string.char(len - 1) .. data:sub(pos, pos + len - 1)
    pos = pos + len
  end
  return table.concat(out)
end

local b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/"
function L.base64(s)
  local out = {}
  for i = 1, #s, 3 do
    local a, b, c = s:byte(i, i + 2)
    local n = (a << 16) | ((b or 0) << 8) | (c or 0)
    local k = { (n >> 18) & 63, (n >> 12) & 63, (n >> 6) & 63, n & 63 }
    out[#out + 1] = b64:sub(k[1] + 1, k[1] + 1) .. b64:sub(k[2] + 1, k[2] + 1)
        .. (b and b64:sub(k[3] + 1, k[3] + 1) or "=") .. (c and b64:sub(k[4] + 1, k[4] + 1) or "=")
  end
  return table.concat(out)
end

-- FNV-1a 64 (dataset manifests and label files); Lua integers wrap like u64.
function L.fnv1a64(s)
  local h = -3750763034362895579 -- 0xcbf29ce484222325
  for i = 1, #s do h = (h ~ s:byte(i)) * 0x100000001b3 end
  return h
end

-- A deterministic byte stream (xorshift64*).
function L.random(seed)
  local x = seed | 1
  local r = {}
  function r.next()
    x = x ~ (x << 13)
    x = x ~ (x >> 7)
    x = x ~ (x << 17)
    return x
  end
  function r.bytes(n)
    local t = {}
    for i = 1, n do t[i] = string.char(r.next() & 0xFF) end
    return table.concat(t)
  end
  return r
end

-- Byte surgery.
function L.flip(s, pos, mask)
  pos = math.min(math.max(pos, 1), #s)
  return s:sub(1, pos - 1) .. string.char(s:byte(pos) ~ (mask or 0xFF)) .. s:sub(pos + 1)
end
function L.set(s, pos, bytes) return s:sub(1, pos - 1) .. bytes .. s:sub(pos + #bytes) end
function L.cut(s, n) return s:sub(1, n) end

function L.read(path)
  local f = assert(io.open(path, "rb"))
  local s = f:read("a")
  f:close()
  return s
end

-- Categories: L.category(root, name, about) opens CAT/manifest.tsv; cat:file(rel, bytes) writes a
-- case file; cat:case(id, expect, needle, command) adds a manifest line; cat:close().
function L.category(root, name, about)
  local dir = root .. "/" .. name
  xg.fs.mkdir(dir)
  local c = { dir = dir, name = name, lines = {}, ids = {}, files = {} }
  c.lines[1] = "# " .. name .. ": " .. about
  c.lines[2] = "# Generated by tests/corpus/generate.lua; run by tests/corpus/run_corpus.sh."
  c.lines[3] = "# id<TAB>expect<TAB>needle<TAB>command ({x} xgrasp, {d} this folder, {r} repo, {w} scratch, {o} output)"
  function c:file(rel, bytes)
    local path = dir .. "/" .. rel
    local parent = path:match("^(.*)/[^/]*$")
    if parent then xg.fs.mkdir(parent) end
    local f = assert(io.open(path, "wb"))
    f:write(bytes)
    f:close()
    self.files[rel] = true
    return rel
  end
  function c:case(id, expect, needle, command)
    assert(not self.ids[id], "duplicate case id " .. id)
    assert(expect == "refused" or expect:match("^accepted"), expect)
    assert(not id:find("[%s\t]"), id)
    assert(not command:find("\t") and not needle:find("\t"))
    self.ids[id] = true
    self.lines[#self.lines + 1] = table.concat({ id, expect, needle ~= "" and needle or "-", command }, "\t")
  end
  function c:close()
    local f = assert(io.open(dir .. "/manifest.tsv", "wb"))
    f:write(table.concat(self.lines, "\n") .. "\n")
    f:close()
    local n = #self.lines - 3
    print(("%-10s %3d cases"):format(name, n))
    return n
  end
  return c
end

return L
