for _, n in ipairs(xg.fs.list('/etc')) do print(n) end
