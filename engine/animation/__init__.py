"""Animation jobs over arrays (ozz-animation's shape): sampling -> local-to-world ->
palette -> skinning, each a function of data with no state; playback and blending on top."""
