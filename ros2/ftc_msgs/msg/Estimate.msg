# Follower i's estimate of the leader state for period step (ftc's idl/ftc_msgs.idl, Estimate).
uint32 agent      # follower index i, 1..N
int64 step        # period k, t_k = k h
float64[3] xhat   # estimate of x0(t_k), m, per axis (entries from the dimension d on are 0)
float64[3] vhat   # estimate of v0(t_k), m/s, per axis
int64 stamp_ns    # sender wall clock, ns since the Unix epoch
