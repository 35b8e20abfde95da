<robot name='empty'/>
