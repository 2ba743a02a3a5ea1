# The last message of a bag recorded by lpv_tracker_plant (~bag, sim.launch record:=true), on
# /lpv_tracker/recording: how many messages of each topic the run produced and the bag holds.
# tools/bag_metrics.py checks every topic of the bag against it; a bag without it is incomplete.
Header header

string mode            # lockstep | realtime
uint64 steps           # control periods simulated
string[] topics        # resolved topic names
uint64[] counts        # messages of topics[i] in the bag
