# The control u held over [t_k, t_k+1) (ftc's idl/ftc_msgs.idl, Control).
uint32 agent
int64 step
float64 u         # m/s^2
int64 stamp_ns
