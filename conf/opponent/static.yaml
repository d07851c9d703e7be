# Study I: Robocode's sample team MyFirstTeam (MyFirstLeader + 4 MyFirstDroid), scripted.
name: static              # static or learning
