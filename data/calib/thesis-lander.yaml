%YAML:1.0
---
# The thesis's lander (2009): two Philips SPC900NC webcams, 400 mm apart on a bar on a
# PTU-46-70, mast 1.5 m. Format: docs/calibration-format.md. Errata resolved as
# docs/seed-errata.md explains. Lengths in millimetres.
format: "rosa-calibration/1"
units: "mm"
# Table 3 (individual calibration; the values used for everything in the thesis).
left:
   image_width: 640
   image_height: 480
   fx: 776.32
   fy: 775.02
   ox: 332.12
   oy: 266.70
   skew: 0.
   distortion: [ -0.020, -0.007, 0.003, 0.002, 0. ]   # k1 k2 p1 p2 k3
right:
   image_width: 640
   image_height: 480
   fx: 768.94
   fy: 766.85
   ox: 326.90
   oy: 233.08
   skew: 0.
   distortion: [ -0.015, -0.042, 0.001, 0.001, 0. ]
# Table 2: X_right = R X_left + T. R is the nearest rotation (SVD) of the printed matrix
# [0.9995 -0.0026 0.0300; 0.0011 0.9987 0.0505; -0.0301 -0.0505 0.9983] (erratum 3).
stereo:
   R: [ 0.9995463953, -0.0026091425, 0.0300032655,
        0.0010903121,  0.9987220737, 0.0505275250,
       -0.0300967570, -0.0504718926, 0.9982718935 ]
   T: [ -398.55997, -0.27456, 3.47171 ]
lander:
   # Table 4: P_c = R1 P_w + T1 (chessboard to initial left camera). R1 is the nearest
   # rotation (SVD) of the printed [-0.0283 0.9996 0.0040; 0.2383 0.0029 -0.9712;
   # -0.9708 -0.0284 -0.2383], whose singular values are 1.004, 1.000, 0.996 (erratum 3).
   R1: [ -0.0282861936,  0.9995998653,  0.0000238384,
          0.2381940473,  0.0067634609, -0.9711940339,
         -0.9708055867, -0.0274657043, -0.2382900502 ]
   T1: [ -55.82, 168.73, 1169.67 ]
   # Eq. 4.24: P_w = P_p + T2 (PTU initial frame to chessboard), measured.
   T2: [ 1080., 240., 372. ]
   # Eq. 4.26: P_p = P_b + T3 (base frame to PTU initial frame), measured: the rotation
   # centre is 1511 mm above the foot of the mast. Printed sign kept (erratum 2).
   T3: [ 0., 12.65, -1511. ]
   # +1: the thesis's model, positive pan turns the head counter-clockwise seen from above.
   pan_sign: 1
