debug.sethook(function() end, '', 1)
return {}
