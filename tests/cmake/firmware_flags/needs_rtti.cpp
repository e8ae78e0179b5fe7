// A tick-path file that needs RTTI: compiled with the firmware image's flags, it must fail.
struct Port {
  virtual ~Port() = default;
};
struct CanPort : Port {};

bool is_can(Port& port) { return dynamic_cast<CanPort*>(&port) != nullptr; }
