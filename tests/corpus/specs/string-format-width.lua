local s = string.format('%99999999999d', 1)
return {}
