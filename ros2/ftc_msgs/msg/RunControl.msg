# Orchestrator -> every process (ftc's idl/ftc_msgs.idl, RunControl).
uint32 command    # 1 = start, 2 = stop
int64 t0_ns       # common start time (wall clock, ns) for real-time runs
int64 seq         # increases with every command
string writers    # START: the run's writer table, "topic=GUID;..."
string mac        # HMAC-SHA256 of the command under the run key (docs/security.md, "Run key")
