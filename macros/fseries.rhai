// macro fseries
