"""EKF sensor fusion of IMU, DVL, depth, acoustic and GPS fixes."""
