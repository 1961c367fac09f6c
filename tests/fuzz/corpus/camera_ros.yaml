image_width: 640
image_height: 480
camera_matrix:
  rows: 3
  cols: 3
  data: [500, 0, 320.5, 0, 505, 240.25, 0, 0, 1]
distortion_model: plumb_bob
D: [0.05, -0.01, 0, 0, 0]
