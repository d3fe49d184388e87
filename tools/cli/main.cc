// The `spot` command line tool (placeholder until the subcommands land).
#include <cstdio>
int main() { std::puts("spot"); return 0; }
