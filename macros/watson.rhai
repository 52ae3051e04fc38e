// macro watson
