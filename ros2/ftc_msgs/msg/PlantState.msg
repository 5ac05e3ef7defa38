# The plant state of one agent at t_k, agent 0 = the leader (ftc's idl/ftc_msgs.idl, PlantState).
uint32 agent
int64 step
float64 x         # m
float64 v         # m/s
int64 stamp_ns
