os.execute('touch escaped-spec')
return {}
