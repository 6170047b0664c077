module eulerlab-adapter

// go 1.18: builds with Debian's golang-go and with any newer toolchain, offline (no dependencies).
go 1.18
