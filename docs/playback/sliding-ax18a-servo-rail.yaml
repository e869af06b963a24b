# As sliding-ax18a.yaml, but the rail driven by an AX-18A too (id 1), on a rack and pinion: a
# pinion of 20 mm pitch radius moves the carriage 20 mm per servo radian (104.7 mm over 300 deg).
servo: ax-18a
baudrate: 1000000
joints:
  rail: {type: servo, id: 1, zero: 20, direction: 1, length_per_rad: 20.0, range: [-2.0, 100.0]}
  joint2: {type: servo, id: 2, zero: 1125.8, direction: 1, gear_ratio: 1.0}
  joint3: {type: servo, id: 3, zero: 512, direction: 1, gear_ratio: 1.0}
  joint4: {type: servo, id: 4, zero: 512, direction: 1, gear_ratio: 1.0}
  joint5: {type: servo, id: 5, zero: 512, direction: 1, gear_ratio: 1.0}
  joint6: {type: servo, id: 6, zero: 512, direction: 1, gear_ratio: 1.0}
  joint7: {type: servo, id: 7, zero: 512, direction: 1, gear_ratio: 1.0}
