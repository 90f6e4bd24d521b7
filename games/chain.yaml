# A hanging chain: capsule links 0.1 m long, 0.1 kg each, joined by ball joints, the first
# on a fixed anchor, released straight at 30 degrees from the vertical.
# engine run games/chain.yaml --set chain.links=200 --set chain.release_angle=90
name: chain
plugins: [hw4]
settings:
  title: "engine: chain"
physics: {integrator: rattle, substeps: 4, floor: false}  # long chains hang through the floor
chain: {links: 10, link_length: 0.1, mass: 0.1, radius: 0.012, release_angle: 30.0, anchor: [0.0, 2.5, 0.0]}
entities:
  - name: camera
    camera: {target: [0, 1.9, 0], distance: 3.2, yaw: 0.0, pitch: 0.1}
  - name: anchor
    transform: {position: [0.0, 2.5, 0.0]}
    shape: {kind: sphere, radius: 0.025}
    material: {color: [0.2, 0.2, 0.2]}
