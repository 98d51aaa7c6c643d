image: floor.pgm
resolution: 1e300
origin: [0, 0, 0]
