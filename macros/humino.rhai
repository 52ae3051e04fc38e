// macro humino
