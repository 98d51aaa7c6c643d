building:
  rooms: 8
  seed: 2
robots: 5
strategy: nearest
time_limit_s: 900
