# Orbits the camera with a left drag, zooms with the wheel, then walks the target with W and D.
scene: games/empty.yaml
dt: 0.016666666666666666
window: [1280, 720]
events:
  - {frame: 5, type: mouse_press, x: 640, y: 360, button: left}
  - {frame: 6, type: mouse_drag, x: 660, y: 355, dx: 20, dy: -5, buttons: [left]}
  - {frame: 7, type: mouse_drag, x: 700, y: 350, dx: 40, dy: -5, buttons: [left]}
  - {frame: 8, type: mouse_release, x: 700, y: 350, button: left}
  - {frame: 10, type: mouse_scroll, x: 700, y: 350, scroll_y: 2}
  - {frame: 12, type: key_press, key: W}
  - {frame: 42, type: key_release, key: W}
  - {frame: 42, type: key_press, key: D}
  - {frame: 60, type: key_release, key: D}
