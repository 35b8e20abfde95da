-- Make a diagnostic image: xgrasp viz NAME [options] (see xgrasp viz --help). Each image is a
-- script in scripts/viz/NAME.lua that returns a function of its arguments.
require("cli").dispatch("viz", "viz", "images", arg)
