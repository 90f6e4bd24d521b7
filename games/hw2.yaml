# hw2: the guy walks a C1 cubic Bezier path through assets/character_path_points.txt,
# easing in from rest, cruising, and easing out to a stop at the last point, his walk
# cycle synced to his speed and his body turned towards a point a little ahead.
# SPACE cycles the render modes (hw1); try --set entities.guy.path_walk.speed=1.6
name: hw2
plugins: [hw1, hw2]
settings:
  title: "engine: hw2 - path following"
  grid_size: 24.0
entities:
  - name: camera
    camera: {target: [1.0, 0.5, 1.0], distance: 17.0, yaw: 0.35, pitch: 0.75}
  - name: guy
    transform: {position: [0, 0, -6]}
    character: {model: assets/lowpoly_guy.glb, clip: walk}
    foot_lock: {}           # planted feet stay put while the body turns over them
    path_walk:
      points: assets/character_path_points.txt
      tangent_factor: 0.15
      speed: 1.2
      ease_in: 1.5
      ease_out: 2.0
      ease: parabolic
      lookahead: 0.8
