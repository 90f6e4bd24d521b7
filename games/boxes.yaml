# Boxes, a sphere and a capsule dropped onto the floor (friction 0.5).
name: boxes
settings:
  title: "engine: resting bodies"
picking: {key: SPACE}
physics: {integrator: rattle, substeps: 4, friction: 0.5}
entities:
  - name: camera
    camera: {target: [0, 0.4, 0], distance: 4.0, yaw: 0.5, pitch: 0.3}
  - name: box
    transform: {position: [-0.8, 0.3, 0.0]}
    shape: {kind: box, size: [0.4, 0.4, 0.4]}
    material: {color: [0.85, 0.35, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: tilted
    transform: {position: [0.0, 0.5, 0.0], rotation: [0.2, 0.1, 0.1, 0.97]}
    shape: {kind: box, size: [0.5, 0.2, 0.3]}
    material: {color: [0.85, 0.75, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: ball
    transform: {position: [0.8, 0.6, 0.0]}
    shape: {kind: sphere, radius: 0.15}
    material: {color: [0.25, 0.55, 0.85]}
    rigid_body: {mass: 0.5}
    pickable: {mode: spring}
  - name: pill
    transform: {position: [0.0, 0.4, 0.8], rotation: [0.0, 0.0, 0.5, 0.866]}
    shape: {kind: capsule, radius: 0.08, height: 0.3}
    material: {color: [0.35, 0.75, 0.4]}
    rigid_body: {mass: 0.5}
    pickable: {mode: spring}
