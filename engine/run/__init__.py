"""Running a scene: the App and its fixed-step loop, the runner (no OpenGL, offscreen or a
window), the library's Sim, input and replays, the dump, the state check, video, watch,
progress bars, run lengths and scene tests."""
