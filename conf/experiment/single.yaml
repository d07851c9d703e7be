# One case (composed from opponent / commander / driver / gunner): 25 replications x 1500 rounds.
name: single              # experiment name
replications: 25          # battles per case, run as one batch (paper: 25)
rounds: 1500              # rounds per battle (paper: 1500)
epoch_rounds: 55          # rounds per epoch of the learning curve (paper: 55)
cases: []                 # empty: the single composed case
