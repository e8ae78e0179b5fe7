// The control: a file that needs neither compiles with the same command.
int add(int a, int b) { return a + b; }
