# The leader state at t_k (ftc's idl/ftc_msgs.idl, LeaderState).
int64 step        # period k
float64 x         # x0(t_k), m
float64 v         # v0(t_k), m/s
int64 stamp_ns    # sender wall clock, ns
