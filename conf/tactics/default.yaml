# The [A] parameters that turn the role actions of Tables 3-5 into Robocode commands (DESIGN §3.3-3.4).
commander_turns: 16       # a commander action completes after this many turns (or when its target dies)
radar_lock_factor: 2.0    # radar lock turns by this times the angle to the target, so it scans it every turn (>= 1)
move_distance: 100.0      # px moved by advance / retreat / spread out
random_distance_min: 50.0 # px, shortest random move
random_distance_max: 200.0  # px, longest random move
driver_max_turns: 40      # a driver action completes after this many turns at the latest
idle_turns: 10            # do-not-move / do-not-fire (or nothing to aim at) complete after this many turns
aim_tolerance_deg: 2.0    # the gunner fires once cool and within this angle of its aim, degrees
fire_power: 3.0           # bullet power (3 -> 16 damage, the paper's 16), in [0.1, 3]
gunner_max_turns: 60      # a gunner action completes after this many turns at the latest
recent_turns: 20          # a message younger than this many turns is "recent" (Table 2)
help_damage: 10.0         # a hit of at least this damage makes the victim call for help (Table 2 BigDamage)
