"""Graphics: the pyglet window or headless EGL context, GLSL programs from `shaders/`,
lit primitives, the floor grid, debug lines, overlay and screenshots. Only this package
(and the CLI's run loop) imports pyglet."""
