"""Words grounded in what the robot senses (Thomason et al. IJCAI 2016, "I Spy"): the dataset,
the games people played, a classifier per word over every behaviour x sense, and the paper's
evaluations (Table 3 and Figure 13 of the BWIBots paper)."""
