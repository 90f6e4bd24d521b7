# The foundation's scene: a floor grid, three lit primitives and the orbit camera.
# engine run games/empty.yaml            (a window; W/A/S/D, left-drag, right-drag, wheel)
# engine run games/empty.yaml --headless --frames 120 --screenshot out.png
name: empty
settings:
  window: [1280, 720]
  title: "engine: empty scene"
entities:
  - name: camera
    camera: {target: [0, 0.6, 0], distance: 5.5, yaw: 0.6, pitch: 0.35}
  - name: box
    transform: {position: [-1.4, 0.4, 0], rotation: [0, 0.2588190, 0, 0.9659258]}
    shape: {kind: box, size: [0.8, 0.8, 0.8]}
    material: {color: [0.85, 0.35, 0.25]}
  - name: sphere
    transform: {position: [0, 0.5, 0.2]}
    shape: {kind: sphere, radius: 0.5}
    material: {color: [0.25, 0.55, 0.85]}
  - name: capsule
    transform: {position: [1.4, 0.65, 0]}
    shape: {kind: capsule, radius: 0.3, height: 0.7}
    material: {color: [0.35, 0.75, 0.40]}
