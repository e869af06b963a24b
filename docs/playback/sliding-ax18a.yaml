# The paper's sliding arm (scenario paper/sliding-two-holes) on AX-18A servos, Dynamixel protocol 1.0.
# Joint angles in rad, the rail in mm (the scenario's unit). AX-18A: goal 0-1023 over 300 degrees
# (195.4 units per rad), 512 at the centre of travel.
servo: ax-18a
baudrate: 1000000
joints:
  # The rail on a lead screw: 2 mm pitch, 200 full steps x 8 microsteps per turn = 0.00125 mm/step.
  rail: {type: stepper, length_per_step: 0.00125, zero: 0, direction: 1, max_speed: 100.0, range: [-5.0, 150.0]}
  # The first revolute joint works around -pi (its link points back along the rail): the horn is
  # mounted so that joint angle -pi is the servo's centre, 512 + 195.4 * pi = 1125.8 at angle 0.
  joint2: {type: servo, id: 2, zero: 1125.8, direction: 1, gear_ratio: 1.0}
  joint3: {type: servo, id: 3, zero: 512, direction: 1, gear_ratio: 1.0}
  joint4: {type: servo, id: 4, zero: 512, direction: 1, gear_ratio: 1.0}
  joint5: {type: servo, id: 5, zero: 512, direction: 1, gear_ratio: 1.0}
  joint6: {type: servo, id: 6, zero: 512, direction: 1, gear_ratio: 1.0}
  joint7: {type: servo, id: 7, zero: 512, direction: 1, gear_ratio: 1.0}
