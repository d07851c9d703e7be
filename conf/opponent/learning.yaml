# Study II: the same PAL learner with personality none on the opponent team.
name: learning            # static or learning
