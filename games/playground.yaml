# Every assignment in one engine: the guy walks hw2's path (hw1's skinning, hw2's path
# following) past hw4's physics: a chain swinging from a post, a stack of crates and a
# ball on the floor. SPACE toggles pick mode: drag a crate or the ball.
name: playground
plugins: [hw1, hw2, hw4]
settings:
  title: "engine: playground"
  grid_size: 24.0
picking: {key: SPACE}
physics: {integrator: rattle, substeps: 2, friction: 0.5}
chain: {links: 10, link_length: 0.2, mass: 0.2, radius: 0.035, release_angle: 70.0, anchor: [-7.5, 2.5, 0.0]}
entities:
  - name: camera
    camera: {target: [0.0, 0.5, 0.0], distance: 17.0, yaw: 0.35, pitch: 0.75}
  - name: guy
    transform: {position: [0, 0, -6]}
    character: {model: assets/lowpoly_guy.glb, clip: walk}
    foot_lock: {}
    path_walk: {points: assets/character_path_points.txt, speed: 1.2, ease_in: 1.5, ease_out: 2.0}
  - name: post
    transform: {position: [-7.5, 1.25, 0.0]}
    shape: {kind: box, size: [0.1, 2.5, 0.1]}
    material: {color: [0.3, 0.3, 0.35]}
  - name: crate0
    transform: {position: [7.0, 0.25, -2.0]}
    shape: {kind: box, size: [0.5, 0.5, 0.5]}
    material: {color: [0.8, 0.55, 0.3]}
    rigid_body: {mass: 2.0}
    pickable: {mode: spring}
  - name: crate1
    transform: {position: [7.0, 0.75, -2.0]}
    shape: {kind: box, size: [0.5, 0.5, 0.5]}
    material: {color: [0.7, 0.45, 0.25]}
    rigid_body: {mass: 2.0}
    pickable: {mode: spring}
  - name: ball
    transform: {position: [6.5, 1.5, 0.5]}
    shape: {kind: sphere, radius: 0.25}
    material: {color: [0.9, 0.85, 0.3]}
    rigid_body: {mass: 1.0, restitution: 0.6}
    pickable: {mode: spring}
