# Study II: the same PAL learner on the opponent team, personality none (the paper's).
name: learning            # static or learning
commander: none           # the opponent's personalities: a name, a vector [A_S, A_N, A_T, A_F] or one per robot
driver: none              #   (e.g. opponent.commander=TS, opponent.gunner=[FN,TS,TS,TS,TS])
gunner: none
