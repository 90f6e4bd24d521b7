# The recorded orbit / zoom / walk replay moves the camera as the controls promise,
# and leaves the objects where the scene put them.
scene: games/empty.yaml
replay: tests/replays/empty_orbit.yaml
expect:
  # two left drags of 20 + 40 px across a 720 px window turn the yaw by -60/720*pi
  - {at: last, value: entities.camera.camera.yaw, approx: 0.338200, tol: 1.0e-5}
  # two scroll notches zoom by 0.9^2
  - {at: last, value: entities.camera.camera.distance, approx: 4.455, tol: 1.0e-9}
  - {at: all, value: entities.box.position.1, approx: 0.4, tol: 1.0e-12}
  - {at: [0, 11], distance: [entities.camera.camera.target, entities.sphere.position], approx: 0.2236068, tol: 1.0e-6}
