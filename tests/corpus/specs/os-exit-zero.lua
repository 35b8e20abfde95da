os.exit(0)
