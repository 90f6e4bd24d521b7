# Ten 0.2 m boxes (1 kg each) stacked on the floor, friction 0.5: they should stand still.
# engine run games/stack.yaml ; engine plot games/stack.yaml out.png
name: stack
settings:
  title: "engine: a stack of ten boxes"
picking: {key: SPACE}
physics: {integrator: rattle, substeps: 4, friction: 0.5}
entities:
  - name: camera
    camera: {target: [0, 1.0, 0], distance: 4.5, yaw: 0.6, pitch: 0.25}
  - name: box0
    transform: {position: [0.0, 0.1, 0.0]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.85, 0.35, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: box1
    transform: {position: [0.0, 0.3, 0.0]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.9, 0.6, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: box2
    transform: {position: [0.0, 0.5, 0.0]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.85, 0.35, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: box3
    transform: {position: [0.0, 0.7, 0.0]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.9, 0.6, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: box4
    transform: {position: [0.0, 0.9, 0.0]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.85, 0.35, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: box5
    transform: {position: [0.0, 1.1, 0.0]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.9, 0.6, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: box6
    transform: {position: [0.0, 1.3, 0.0]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.85, 0.35, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: box7
    transform: {position: [0.0, 1.5, 0.0]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.9, 0.6, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: box8
    transform: {position: [0.0, 1.7, 0.0]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.85, 0.35, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: box9
    transform: {position: [0.0, 1.9, 0.0]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.9, 0.6, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
