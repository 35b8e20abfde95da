return "2f-v1"
