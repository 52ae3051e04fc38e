// macro fnseries
