// macro schacc
