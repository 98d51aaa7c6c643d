image: floor.pgm
resolution: 0.05
origin: [1e15, 0, 0]
