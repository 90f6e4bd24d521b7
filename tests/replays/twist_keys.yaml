# twist.yaml: K at frame 10 swaps the two arms' skinning methods, K at frame 40 swaps them back.
scene: games/twist.yaml
dt: 0.016666666666666666
window: [1280, 720]
events:
  - {frame: 10, type: key_press, key: K}
  - {frame: 11, type: key_release, key: K}
  - {frame: 40, type: key_press, key: K}
  - {frame: 41, type: key_release, key: K}
