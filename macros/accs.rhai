// macro accs
