# hw1 keys: SPACE twice (bones, then transparent skin with bones), 1 (idle), 3 (wave),
# P twice (pause, resume), + twice and - once (speed 1.25^2 / 1.25 = 1.25).
scene: games/hw1.yaml
dt: 0.016666666666666666
window: [1280, 720]
events:
  - {frame: 10, type: key_press, key: SPACE}
  - {frame: 11, type: key_release, key: SPACE}
  - {frame: 20, type: key_press, key: SPACE}
  - {frame: 21, type: key_release, key: SPACE}
  - {frame: 30, type: key_press, key: '1'}
  - {frame: 31, type: key_release, key: '1'}
  - {frame: 60, type: key_press, key: '3'}
  - {frame: 61, type: key_release, key: '3'}
  - {frame: 90, type: key_press, key: P}
  - {frame: 91, type: key_release, key: P}
  - {frame: 100, type: key_press, key: P}
  - {frame: 101, type: key_release, key: P}
  - {frame: 110, type: key_press, key: PLUS}
  - {frame: 111, type: key_press, key: PLUS}
  - {frame: 112, type: key_press, key: MINUS}
  - {frame: 130, type: key_release, key: MINUS}
