building:
  rooms: 4
robots: 2
strategy: "ÿþminpos"
