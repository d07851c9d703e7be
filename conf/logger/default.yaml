# What a run writes while it runs.
tensorboard: true         # TensorBoard event files in each case folder
checkpoint_minutes: 5.0   # write a checkpoint this often (also at the end and on Ctrl-C / SIGTERM)
progress: true            # progress bar on stderr: rounds done, battle-turns/s, ETA
qtable_images: true       # Q-table heatmaps in TensorBoard at the end
battle_clip: true         # an animated GIF of one round (replication 0, final tables) in TensorBoard at the end
