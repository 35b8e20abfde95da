local t = { name = 'x', source = 'y', w_min_mm = 0, w_max_mm = 70, band_mm = 10 }
t.fingers = { t, t }
return t
